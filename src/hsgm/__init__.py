"""hsgm: the Hierarchical Semantic-Geometric Map for zero-shot VLN-CE.

Layers (dependencies point downward): cli -> eval -> viz -> agent -> planning ->
control -> mapping -> perception -> datasets -> sim -> scenes -> geometry.
"""

__version__ = "0.1.0"
