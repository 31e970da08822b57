"""The package list, which pyproject.toml cannot state: it differs between a wheel and an
editable install.

* ``wbj`` and its subpackages;
* ``wbj.studies``: the study specs, kept in the checkout's ``studies/`` (where the README's
  commands name them) and installed as package data beside ``wbj``
  (:func:`wbj.experiments.paths.study_spec` finds them either way);
* ``derivations``: the sympy derivations that regenerate ``wbj/generated/``, the URDFs and the
  MJCFs. A developer's tool that rewrites the checkout it runs from, so it is importable in the
  editable install of a checkout (``pip install -e .``, requirements.txt's last line; the
  notebooks and ``python -m derivations`` use it) and never installed by a wheel, which does not
  claim the top-level name ``derivations``. Its modules import one another as
  ``derivations.*``, so it cannot be moved under ``wbj`` by a package-dir mapping alone.
"""

import sys

from setuptools import find_namespace_packages, find_packages, setup

EDITABLE = "editable_wheel" in sys.argv  # setuptools' PEP 660 build (pip install -e .)

# namespace packages too: wbj.assets and wbj.generated hold data files only
packages = [
    *find_namespace_packages(include=["wbj", "wbj.*"], exclude=["*.__pycache__"]),
    "wbj.studies",
]
if EDITABLE:
    packages += find_packages(include=["derivations", "derivations.*"])

setup(packages=packages, package_dir={"wbj.studies": "studies"})
