"""A run's files: the inputs read and checked, the outputs written with their provenance (figures included),
the contact-geometry and animation outputs.

May import ``assessment.runs``, ``assessment.plots`` and everything below them.
"""
