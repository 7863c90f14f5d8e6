# Tests for core/flight: added by its implementation.
