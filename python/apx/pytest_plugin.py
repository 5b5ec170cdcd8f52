"""The pytest fixture `apx_certified`: apx.exact, cached on disk (pytest's cache folder) by a
hash of the model, the policy, the horizon and the options, so that a suite of many checks
computes each certified value once. Enable it with `pytest -p apx.pytest_plugin`, or
`pytest_plugins = ["apx.pytest_plugin"]` in a conftest.py."""
import hashlib
import json

import pytest

import apx


class CertifiedCache:
    def __init__(self, cache):
        self._cache = cache
        self.hits = self.misses = 0

    def __call__(self, model, policy, horizon, **options):
        key = json.dumps([model._m.to_json(), policy._p.to_json(model._m), int(horizon),
                          sorted(options.items())], sort_keys=True)
        name = "apx/" + hashlib.sha256(key.encode()).hexdigest()
        stored = self._cache.get(name, None)
        if stored is None:
            self.misses += 1
            stored = apx._translate(apx._apx.exact, model._m, policy._p, int(horizon), *_positional(options))
            self._cache.set(name, stored)
        else:
            self.hits += 1
        return apx.Result(stored, policy)


def _positional(o):
    return (o.get("arithmetic", "auto"), o.get("mode", "auto"), bool(o.get("gradient", True)),
            bool(o.get("hessian", False)), int(o.get("threads", 1)), int(o.get("precision", 128)),
            str(o.get("log_base", "2")), float(o.get("max_work", 5e6)), float(o.get("max_seconds", 1800)))


@pytest.fixture(scope="session")
def apx_certified(request):
    """apx_certified(model, policy, horizon, **apx.exact options) -> apx.Result, cached."""
    return CertifiedCache(request.config.cache)
