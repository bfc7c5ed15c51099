"""The tool's version: one place, read by setup.cfg (attr:), run.json and every stored point's inputs."""
TOOL_VERSION = "0.2.0"
"""0.2.0: the five-mass model with ground-fixed wheelsets and bump stops in the stage laws, its Newton tolerance
1e-3, the search's secant roots: stored points of 0.1.0 are recomputed (the version is part of their inputs)."""
