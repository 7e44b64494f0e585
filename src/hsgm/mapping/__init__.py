"""The Hierarchical Semantic-Geometric Map: geometric, semantic and decision levels, and the BEV."""
