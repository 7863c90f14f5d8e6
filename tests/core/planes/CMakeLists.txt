# Tests for core/planes: added by its implementation.
