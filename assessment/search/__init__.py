"""The search for a point's critical wind speed: a point's evaluation (the model behind the contract, the
filtered unloading it gives), the reruns in windows, the bracket and root search.

May import ``assessment.criterion``, ``assessment.settings``, ``assessment.plots``, ``wind`` and ``vehicles``
(the contract, the registry: never a model by name).
"""
