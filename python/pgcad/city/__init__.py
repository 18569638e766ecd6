"""Virtual cities from GIS data: building semantics (:mod:`pgcad.city.semantics`) and,
built on them, the city generator.

Examples
--------
>>> from pgcad.city import building_parameters
>>> building_parameters([{"building": "yes", "building:levels": "3"}]).height.tolist()
[9.0]
"""

from pgcad.city.generate import CityResult, generate, load_recipe, run, table
from pgcad.city.recipe import City, Recipe, RecipeError
from pgcad.io.osm.semantics import BuildingParameters, building_parameters, parse_building

__all__ = [
    "BuildingParameters",
    "City",
    "CityResult",
    "building_parameters",
    "Recipe",
    "RecipeError",
    "generate",
    "load_recipe",
    "parse_building",
    "run",
    "table",
]
