"""The five-mass model of EN 14067-6 Annex H (seed sec. 3.1): ``build`` assembles its Exudyn system, ``case``
is its case of the model contract. Its data are the vehicle file's ``mechanics`` block (``vehicles.records``,
shared with the other models). Documentation: docs/five-mass.md.
"""
