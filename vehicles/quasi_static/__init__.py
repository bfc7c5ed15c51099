"""The quasi-static model (docs/quasi-static.md): the five-mass vehicle's equilibrium in numpy, no Exudyn;
``case`` holds the equilibrium and its case of the model contract."""
