"""Information of views about a Gaussian map: diagonal Fisher, FisherRF's EIG
(:mod:`.fisher`) and the appearance EIG with its camera-pose gradient (:mod:`.eig_grad`).

>>> from kinova_splat.splat.info import FisherPrior, eig, appearance_eig
"""

from kinova_splat.splat.info.eig_grad import appearance_eig, appearance_eig_full, eig_weights
from kinova_splat.splat.info.fisher import (
    DEFAULT_PARAMS,
    LAMBDA,
    FisherPrior,
    eig,
    eig_batch,
    greedy_select,
    observed_fisher,
    param_columns,
)

__all__ = [
    "DEFAULT_PARAMS",
    "LAMBDA",
    "FisherPrior",
    "appearance_eig",
    "appearance_eig_full",
    "eig",
    "eig_batch",
    "eig_weights",
    "greedy_select",
    "observed_fisher",
    "param_columns",
]
