"""A run's settings: the scenario record, the one table of wind models, the shipped inputs and
documentation, the exit codes, the tool's version.

May import ``assessment.criterion`` (the filter and decision-rule settings the scenario holds), ``wind`` and
``vehicles``' records.
"""
