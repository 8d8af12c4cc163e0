"""With the compiled extension (shoal.sim, src/python/ext/) in the package, the wheel is tagged for
this interpreter and platform, not as pure Python; without it (a build without the simulator) it
stays pure. The metadata is in pyproject.toml."""
import glob
import os

from setuptools import setup
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))


class ShoalDistribution(Distribution):
    def has_ext_modules(self):
        return bool(glob.glob(os.path.join(HERE, 'shoal', '*.so')))


setup(distclass=ShoalDistribution)
