"""What the OSQP problems of the controller share (the IK's bounded QP, the foot wrench distribution): a fixed CSC
sparsity pattern, so that a problem set up once can be ``update``d each tick with new values read from a dense matrix.
Pure numpy / scipy."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

INF = 1e30  # OSQP's infinity


class CscPattern:
    """The entries of the boolean ``mask`` (a matrix's shape) in CSC order (column by column, rows ascending): the
    pattern of a matrix given to OSQP at setup, whose values ``data`` then reads from a dense matrix of that shape in
    the order OSQP's ``update_data_mat`` expects."""

    def __init__(self, mask: np.ndarray):
        rows, cols = np.nonzero(mask)
        order = np.lexsort((rows, cols))
        self.rows, self.cols = rows[order], cols[order]
        self.shape = mask.shape

    def matrix(self, dense: np.ndarray) -> sp.csc_matrix:
        """The sparse matrix with the pattern's entries of ``dense`` (an entry of value 0 stays in the pattern)."""
        m = sp.csc_matrix((self.data(dense), (self.rows, self.cols)), shape=self.shape)
        m.sort_indices()
        return m

    def data(self, dense: np.ndarray) -> np.ndarray:
        """The pattern's entries of ``dense``, in CSC order."""
        return dense[self.rows, self.cols]
