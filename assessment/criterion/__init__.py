"""The criterion: the wheel unloading, its low-pass filter, the statistics of the stochastic method
(Annex J), the reference curves, how a point is judged against them, and a run's verdict per curve.

Pure: imports only ``wind``, the vehicle records and contract, and this folder; nothing else of the assessment.
"""
