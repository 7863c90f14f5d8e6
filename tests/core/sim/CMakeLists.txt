# Tests for core/sim: added by its implementation.
