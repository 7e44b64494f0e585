"""hsgm.agent."""
