# Cross-module tests.
