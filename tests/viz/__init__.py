"""Tests of hsgm.viz."""
