# Tests for core/pipeline: added by its implementation.
