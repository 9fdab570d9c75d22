"""The OmegaConf resolvers of the experiment configs: ``abspath`` and ``path_name``.

``abspath``: a path made absolute in the process that composes the config.
Hydra's ``${hydra:runtime.cwd}`` cannot be used in ``hydra.sweep.dir`` (launchers resolve it before
HydraConfig is set), and a relative sweep directory would land in ``/`` on a Ray worker, whose working
directory is not the driver's. Cached, so the jobs' configs (which copy the master config's cache)
carry the driver's value to every worker.

``path_name``: a name used as one part of a path (a figure's, profile's or method's), refused unless it is one,
naming its field.
"""

from __future__ import annotations

import os

from omegaconf import OmegaConf

from rsma_torchrl.path_names import check_path_name

OmegaConf.register_new_resolver("abspath", lambda path: os.path.abspath(path), use_cache=True, replace=True)

OmegaConf.register_new_resolver("path_name", check_path_name, replace=True)  # ${path_name:method.name,${method.name}}
