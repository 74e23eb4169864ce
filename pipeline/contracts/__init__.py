"""pipeline/contracts package."""
