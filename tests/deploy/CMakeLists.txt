# SPDX-License-Identifier: Apache-2.0
# The deploy tier (ctest label deploy): `vsa flash` against the arm64 test board (an arm64 Debian root
# through binfmt_misc + qemu-user-static, sshd in a network namespace joined by a veth pair, the
# test-board stand-in for systemctl). Needs root and the arm64 package (host_tools/vsa package
# --arch arm64, or VSA_DEPLOY_DEB=FILE); skips with the reason where binfmt_misc cannot be mounted.
# The first run makes the board's root (debootstrap, cached under ~/.cache/vsa-board).
add_test(NAME deploy_flash
         COMMAND ${Python3_EXECUTABLE} -m pytest -p no:cacheprovider --rootdir ${PROJECT_SOURCE_DIR} -q -s -rA
                 -m deploy ${CMAKE_CURRENT_SOURCE_DIR}/test_deploy.py)
set_tests_properties(deploy_flash PROPERTIES LABELS deploy TIMEOUT 3600 SKIP_REGULAR_EXPRESSION "[0-9]+ skipped"
                                             ENVIRONMENT "VSA_BUILD=${PROJECT_BINARY_DIR};VSA_ROOT=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
