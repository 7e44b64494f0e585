"""hsgm.sim."""
