"""The pytest fixture `apx_certified`: apx.exact, cached on disk (pytest's cache folder) by a
hash of the compiled module, the model, the policy, the horizon and the options, so that a suite of many checks
computes each certified value once. Enable it with `pytest -p apx.pytest_plugin`, or
`pytest_plugins = ["apx.pytest_plugin"]` in a conftest.py."""
import hashlib
import json

import pytest

import apx


def _build_identity():
    """A hash of the compiled module: values cached by another build of apx are not reused."""
    with open(apx._apx.__file__, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


class CertifiedCache:
    def __init__(self, cache):
        self._cache = cache
        self._build = _build_identity()
        self.hits = self.misses = 0

    def __call__(self, model, policy, horizon, **options):
        key = json.dumps([self._build, model._m.to_json(), policy._p.to_json(model._m), int(horizon),
                          sorted(options.items())], sort_keys=True)
        name = "apx/" + hashlib.sha256(key.encode()).hexdigest()
        stored = self._cache.get(name, None)
        if stored is None:
            self.misses += 1
            stored = apx._exact_dict(model, policy, horizon, **options)
            self._cache.set(name, stored)
        else:
            self.hits += 1
        return apx.Result(stored, policy)


@pytest.fixture(scope="session")
def apx_certified(request):
    """apx_certified(model, policy, horizon, **apx.exact options) -> apx.Result, cached."""
    return CertifiedCache(request.config.cache)
