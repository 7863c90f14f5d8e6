# Tests for core/nav: added by its implementation.
