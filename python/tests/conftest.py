pytest_plugins = ["apx.pytest_plugin"]
