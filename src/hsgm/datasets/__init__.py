"""hsgm.datasets."""
