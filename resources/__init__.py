"""Robot assets and shipped model files."""
