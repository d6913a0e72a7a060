"""One Drake LeafSystem (or small Diagram) per block of the paper's Fig. 1."""
