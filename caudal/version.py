"""caudal's version: one place, imported by every module that writes it into a result."""

__version__ = "0.5.0"
