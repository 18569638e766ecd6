"""Recipes of the city generator: plain Python files that use the public pgcad API."""
