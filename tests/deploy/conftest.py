# SPDX-License-Identifier: Apache-2.0
def pytest_configure(config):
    config.addinivalue_line("markers", "deploy: the deploy tier (vsa flash against the arm64 test board; root)")
