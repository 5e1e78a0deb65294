"""Motion dictionary: windows, the sparse autoencoder, Lasso coding, DMPs and skills.

The entry points other stages call (units: metres, seconds):

* :func:`load_or_learn` ``(platform, store=None, n_trajectories=10000, n_bases=25,
  seed=0, progress=None)`` -> :class:`MotionDictionary`
* :func:`encode_path` ``(path, dictionary, nnz=None, tol=None)`` -> :class:`Skill`
* :func:`decode_skill` ``(skill, dictionary, goal=None, start=None, time_scale=1.0,
  rate=None)`` -> :class:`~stx.core.path.CartesianPath`
* :func:`read_skill`, :func:`write_skill`: ``.stx`` files.

Modules: :mod:`.windows`, :mod:`.autoencoder`, :mod:`.coding`, :mod:`.dmp`,
:mod:`.model`, :mod:`.learning`, :mod:`.store`, :mod:`.skill`,
:mod:`.skillfile`, :mod:`.library`, :mod:`.pathcsv`, :mod:`.plots`. Importing
this package does not import scikit-learn or matplotlib.
"""

from .model import MotionDictionary
from .skill import Skill, decode_skill, encode_path
from .skillfile import read_skill, write_skill
from .store import default_store, find_dictionary, load_or_learn

__all__ = ["MotionDictionary", "Skill", "decode_skill", "default_store", "encode_path",
           "find_dictionary", "load_or_learn", "read_skill", "write_skill"]
