"""coarse_grain package."""
