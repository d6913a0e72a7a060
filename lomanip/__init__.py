"""lomanip: humanoid loco-manipulation pattern generation and stabilization (Murooka et al., RA-L 2021) in Drake."""

__version__ = "0.1.0"
