# Tests for core/calibration: added by its implementation.
