"""cagebench: polymer bearing-cage strength workbench."""
__version__ = "0.1.0"
