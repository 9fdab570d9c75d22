"""The ``abspath`` OmegaConf resolver: a path made absolute in the process that composes the config.

Hydra's ``${hydra:runtime.cwd}`` cannot be used in ``hydra.sweep.dir`` (launchers resolve it before
HydraConfig is set), and a relative sweep directory would land in ``/`` on a Ray worker, whose working
directory is not the driver's. Cached, so the jobs' configs (which copy the master config's cache)
carry the driver's value to every worker.
"""

from __future__ import annotations

import os

from omegaconf import OmegaConf

OmegaConf.register_new_resolver("abspath", lambda path: os.path.abspath(path), use_cache=True, replace=True)
