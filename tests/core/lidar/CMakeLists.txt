# Tests for core/lidar: added by its implementation.
