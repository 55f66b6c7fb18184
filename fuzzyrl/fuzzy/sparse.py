"""Sparse rule evaluation: only the rules that can fire a row.

A rulebase in which every rule is a conjunction (``min`` or ``product``, no hedges) naming each
input exactly once is a lookup table: the rule of the term tuple ``(t_0, …, t_{n-1})`` (one term
index an input) sits in cell ``Σ_i t_i · stride_i`` of a table of ``Π_i n_i`` cells built at
compile time. A rule's strength is 0 as soon as one of its terms has μ = 0, so only the
combinations of each row's *nonzero* terms can fire: with strong partitions (each point in at
most two terms of an input) that is at most ``2^n`` rules a row — 32 of the 16 807 of a
5 inputs × 7 terms full grid.

At run time, for a batch of memberships ``M [B, n_terms]``:

1. per input i, ``k_i`` = the most nonzero terms any row has; if ``Π k_i`` is not well below the
   number of rules (:data:`MAX_ACTIVE_FRACTION`), or the batch is small
   (:data:`MIN_DENSE_WORK`), the batch takes the dense path;
2. per input, each row's ``k_i`` strongest terms (its nonzero ones first; a row with fewer
   nonzero terms adds zero-strength combinations, which change no output);
3. their ``K = Π k_i`` combinations: strength = the conjunction of the chosen memberships (input
   by input, in input order), cell = Σ term·stride, rule = table[cell] (cells without a rule
   get strength 0), times the rule weight.

The result, :class:`SparseStrengths`, holds ``rules [B, K]`` and ``values [B, K]``; the outputs
aggregate just those (see ``_Output.evaluate_sparse``), and the dense ``[B, n_rules]`` matrix is
made only when asked for (:meth:`SparseStrengths.dense`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Array = np.ndarray

#: the sparse path runs when at most this fraction of the rules can fire a row (Π k_i ≤ f · R);
#: below it the gathers of K combinations a row cost less than the dense [B, R] stages
MAX_ACTIVE_FRACTION = 1.0 / 16.0
#: and only for batches of at least this many (row, rule) pairs: on fewer, the dense path's
#: dozen numpy calls cost less than the sparse path's thirty (the measured break-even:
#: docs/results.md, inference engine)
MIN_DENSE_WORK = 16_384
#: the lookup table may have at most this many cells per rule (a sparse grid is not worth it)
MAX_CELLS_PER_RULE = 16


@dataclass
class SparseStrengths:
    """Strengths of the rules that can fire each row: ``values[b, k]`` of rule ``rules[b, k]``.

    The other rules of row b have strength 0. Cells of the term grid without a rule appear as
    rule 0 with value 0.
    """

    n_rules: int
    rules: Array  #: [B, K] rule indices
    values: Array  #: [B, K] their strengths (after the rule weights)

    def dense(self) -> Array:
        """The full strength matrix [B, n_rules]."""
        w = np.zeros((len(self.rules), self.n_rules))
        rows, k = np.nonzero(self.values)
        w[rows, self.rules[rows, k]] = self.values[rows, k]
        return w


class SparsePlan:
    """The compiled lookup of a rulebase whose rules are full conjunctions (see module doc).

    Built from the engine's arrays (:class:`fuzzyrl.fuzzy.compiled.CompiledFIS` decides when its
    rules qualify: ``min`` or ``product`` conjunctions of every input, no hedges, no ``or``).
    """

    def __init__(
        self,
        table: Array,
        strides: Array,
        term_var: Array,
        term_local: Array,
        product: bool,
        weights: Array | None,
    ):
        self.n_rules = int((table >= 0).sum())
        self.product = product
        self.weights = weights
        self.table = table  #: cell → rule index, -1 where no rule
        self.full = bool((table >= 0).all())
        self.strides = strides  #: of each input's term index in the cell number
        # [n_inputs, most terms]: each input's columns of M in local order, padded with the
        # column of zeros that strengths() appends (when the inputs differ in their numbers)
        n_inputs, n_terms = len(strides), len(term_var)
        sizes = np.bincount(term_var, minlength=n_inputs)
        self.cols = np.full((n_inputs, sizes.max()), n_terms, dtype=np.intp)
        for i in range(n_inputs):
            mine = np.flatnonzero(term_var == i)
            self.cols[i, term_local[mine]] = mine
        self.padded = bool((self.cols == n_terms).any())
        self.limit = MAX_ACTIVE_FRACTION * self.n_rules

    @classmethod
    def build(
        cls,
        ant_idx: Array,
        term_var: Array,
        term_local: Array,
        product: bool,
        weights: Array | None,
    ) -> SparsePlan | None:
        """The plan, or None when the rules are not such a lookup table or not worth one.

        Parameters
        ----------
        ant_idx
            ``[n_rules, n_inputs]``: the term (memberships column) of each antecedent.
        term_var
            ``[n_terms]``: each column's input.
        term_local
            ``[n_terms]``: each column's index among its input's terms.
        product
            The conjunction is ``product`` (else ``min``).
        weights
            ``[n_rules]`` rule weights, None when all are 1.
        """
        R, n_in = ant_idx.shape
        if MAX_ACTIVE_FRACTION * R < 1.0:
            return None  # too few rules for a row's candidates ever to be few enough
        sizes = np.bincount(term_var, minlength=n_in)
        if float(np.prod(sizes.astype(float))) > MAX_CELLS_PER_RULE * R:
            return None
        variables = term_var[ant_idx]  # [R, n_in]
        if not (np.sort(variables, axis=1) == np.arange(n_in)).all():
            return None  # a rule leaves an input out or names one twice
        strides = np.cumprod([1, *sizes[::-1][:-1]])[::-1]  # row-major over the inputs
        cells = (term_local[ant_idx] * strides[variables]).sum(axis=1)
        if len(np.unique(cells)) != R:
            return None  # two rules with the same antecedents
        table = np.full(int(np.prod(sizes)), -1, dtype=np.intp)
        table[cells] = np.arange(R)
        return cls(table, strides, term_var, term_local, product, weights)

    def strengths(self, M: Array) -> SparseStrengths | None:
        """The candidate rules and their strengths of memberships M [B, n_terms], or None when
        too many rules can fire, or the batch is small (the caller takes the dense path)."""
        B = M.shape[0]
        if B * self.n_rules < MIN_DENSE_WORK:
            return None
        if self.padded:
            M = np.concatenate([M, np.zeros((B, 1))], axis=1)
        P = M.take(self.cols, axis=1)  # [B, n_inputs, most terms]
        counts = np.maximum(np.count_nonzero(P, axis=2).max(axis=0, initial=0), 1).tolist()
        if math.prod(counts) > self.limit:
            return None
        # each row's terms of each input, strongest first (its nonzero ones, then zeros)
        order = np.argsort(-P, axis=2, kind="stable")
        mu = np.take_along_axis(P, order, axis=2)
        op = np.multiply if self.product else np.minimum
        values, cells = mu[:, 0, : counts[0]], order[:, 0, : counts[0]] * self.strides[0]
        for i in range(1, len(counts)):
            k = counts[i]
            values = op(values[:, :, None], mu[:, i, None, :k]).reshape(B, -1)
            cells = (cells[:, :, None] + order[:, i, None, :k] * self.strides[i]).reshape(B, -1)
        rules = self.table[cells]
        if not self.full:
            missing = rules < 0
            rules[missing] = 0
            values[missing] = 0.0
        if self.weights is not None:
            values = values * self.weights[rules]
        return SparseStrengths(self.n_rules, rules, values)
