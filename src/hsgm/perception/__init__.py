"""hsgm.perception."""
