# Tests for core/segmentation: added by its implementation.
