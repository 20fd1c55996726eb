"""One-sample prediction of fitted classifiers in plain numpy, for the per-frame budget (beyond the paper).

scikit-learn predicts a batch well but one sample slowly (a forest of 100
trees takes milliseconds per call: each tree is visited through Python-level
machinery). The online stage classifies one window at a time, so
:func:`compile_estimator` turns a fitted estimator into a small predictor:

* tree ensembles (random forest, extra trees): every tree's nodes in flat
  arrays, all trees walked together, one level per step
  (:class:`CompiledForest`); the class probability is the mean of the trees'
  leaf distributions, as ``predict_proba`` computes it;
* linear models behind a standard scaler (logistic regression): one
  matrix-vector product and a softmax (:class:`CompiledLinear`).

Other estimators are kept as they are. The compiled predictors give the same
probabilities as the estimator (tested against it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["CompiledForest", "CompiledLinear", "compile_estimator"]


@dataclass(frozen=True, eq=False)
class CompiledForest:
    """Flat node arrays of a tree ensemble; ``predict_proba`` walks all trees at once."""

    roots: np.ndarray
    feature: np.ndarray
    threshold: np.ndarray
    children: np.ndarray
    is_leaf: np.ndarray
    value: np.ndarray
    depth: int
    classes_: np.ndarray

    def predict_proba(self, X) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        out = np.empty((X.shape[0], self.value.shape[1]))
        for r, x in enumerate(X):
            node = self.roots
            for level in range(self.depth):
                # children[n] = (right, left): the comparison picks the column
                node = self.children[node, (x[self.feature[node]] <= self.threshold[node]).view(np.int8)]
                if level % 6 == 5 and self.is_leaf[node].all():
                    break
            out[r] = self.value[node].mean(axis=0)
        return out


def _forest(est) -> CompiledForest:
    feats, thrs, lefts, rights, vals, roots = [], [], [], [], [], []
    offset, depth = 0, 0
    for tree in est.estimators_:
        t = tree.tree_
        n = t.node_count
        leaf = t.children_left < 0
        idx = np.arange(n)
        # a leaf points to itself, so extra steps stay on it
        feats.append(np.where(leaf, 0, t.feature))
        thrs.append(np.where(leaf, 0.0, t.threshold))
        lefts.append(np.where(leaf, idx, t.children_left) + offset)
        rights.append(np.where(leaf, idx, t.children_right) + offset)
        v = t.value[:, 0, :].astype(float)
        vals.append(v / np.maximum(v.sum(axis=1, keepdims=True), 1e-300))
        roots.append(offset)
        offset += n
        depth = max(depth, int(t.max_depth))
    left, right = np.concatenate(lefts), np.concatenate(rights)
    children = np.column_stack([right, left]).astype(np.intp)
    return CompiledForest(np.array(roots, dtype=np.intp), np.concatenate(feats).astype(np.intp),
                          np.concatenate(thrs), children, left == np.arange(left.size), np.concatenate(vals), depth,
                          np.asarray(est.classes_))


@dataclass(frozen=True, eq=False)
class CompiledLinear:
    """``softmax(((x - mean) / scale) W^T + b)``: a standardized multinomial linear model."""

    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: np.ndarray
    classes_: np.ndarray

    def predict_proba(self, X) -> np.ndarray:
        z = ((np.atleast_2d(np.asarray(X, dtype=float)) - self.mean) / self.scale) @ self.coef.T + self.intercept
        if z.shape[1] == 1:  # binary logistic regression: one score for the second class
            z = np.hstack([np.zeros_like(z), z])
        z = z - z.max(axis=1, keepdims=True)
        e = np.exp(z)
        return e / e.sum(axis=1, keepdims=True)


def compile_estimator(est) -> Any:
    """A fast one-sample predictor for ``est`` (module docstring), or ``est`` itself."""
    from sklearn.ensemble import ExtraTreesClassifier, RandomForestClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import StandardScaler

    if isinstance(est, (RandomForestClassifier, ExtraTreesClassifier)):
        return _forest(est)
    if isinstance(est, Pipeline) and len(est.steps) == 2:
        sc, lr = est.steps[0][1], est.steps[1][1]
        if isinstance(sc, StandardScaler) and isinstance(lr, LogisticRegression):
            scale = np.where(sc.scale_ > 0, sc.scale_, 1.0) if sc.scale_ is not None else np.ones_like(sc.mean_)
            return CompiledLinear(sc.mean_, scale, lr.coef_, lr.intercept_, lr.classes_)
    return est
