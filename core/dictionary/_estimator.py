"""scikit-learn's estimator API without importing scikit-learn at module import time.

stx imports scikit-learn inside the functions that use it (``stx --help`` and
``import stx.core`` stay light), so estimators cannot inherit from
``sklearn.base.BaseEstimator``. This mixin gives them the same contract:
``get_params``/``set_params`` from the ``__init__`` signature, a repr,
estimator tags and ``set_output``, so ``sklearn.base.clone``, pipelines and
``sklearn.utils.estimator_checks`` treat them like any transformer.
"""

from __future__ import annotations

import inspect


class TransformerAPI:
    """Mixin for transformers whose ``__init__`` stores its keyword arguments unchanged."""

    @classmethod
    def _get_param_names(cls):
        signature = inspect.signature(cls.__init__)
        return sorted(p.name for p in signature.parameters.values()
                      if p.name != "self" and p.kind != p.VAR_KEYWORD)

    def get_params(self, deep=True):
        """Hyper-parameters as a dict (``deep`` is accepted for compatibility)."""
        return {name: getattr(self, name) for name in self._get_param_names()}

    def set_params(self, **params):
        """Set hyper-parameters; unknown names raise ValueError. Returns self."""
        valid = set(self._get_param_names())
        for key, value in params.items():
            if key not in valid:
                raise ValueError(f"Invalid parameter {key!r} for estimator {type(self).__name__}. "
                                 f"Valid parameters are: {sorted(valid)!r}.")
            setattr(self, key, value)
        return self

    def __repr__(self):
        defaults = {p.name: p.default for p in inspect.signature(type(self).__init__).parameters.values()}
        changed = [f"{k}={v!r}" for k, v in self.get_params().items()
                   if not (defaults.get(k) is v or _same(defaults.get(k), v))]
        return f"{type(self).__name__}({', '.join(changed)})"

    def __sklearn_tags__(self):
        from sklearn.utils import InputTags, Tags, TargetTags, TransformerTags

        return Tags(estimator_type=None, target_tags=TargetTags(required=False),
                    transformer_tags=TransformerTags(preserves_dtype=["float64"]),
                    input_tags=InputTags())

    def set_output(self, *, transform=None):
        """Only numpy output is produced; ``transform`` may be None or ``"default"``."""
        if transform not in (None, "default"):
            raise ValueError(f"{type(self).__name__} returns numpy arrays only; "
                             f"set_output(transform={transform!r}) is not supported")
        return self

    def fit_transform(self, X, y=None, **fit_params):
        return self.fit(X, y, **fit_params).transform(X)


def _same(a, b) -> bool:
    try:
        return bool(a == b)
    except Exception:  # arrays and other objects without a scalar ==
        return False
