"""Packaged material data of the FEM stage (read with ``importlib.resources``; never from the developers' shared folder).

- ``mcc_ph102_dpc.csv``: density-dependent DPC parameters d, beta, R of MCC Avicel PH-102.
- ``mcc_ph102_cap_hardening.csv``: cap hardening Pb against plastic volumetric strain ln(RD/0.30).
- ``mcc_ph102_elastic.csv``: Young's modulus and Poisson ratio against RD.

Each file names its source in its header (material tables of the public repository
``taha-re/manuscript-data-density-dependent-friction-tableting``, attributed there to Panos (2007)).
"""
