# SPDX-License-Identifier: Apache-2.0
# The Debian package's unit (label package): systemd-analyze verify on the installed unit, and on
# broken copies of it, which must be refused. The package's contents: host_tools/tests/test_package.py.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME package_unit_verify
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/verify_unit.py --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(package_unit_verify PROPERTIES LABELS package TIMEOUT 300)
# The unit against the real firmware (sim HAL, in a private network namespace; root only, skipped
# otherwise): its capability set carries SCHED_FIFO and mlockall as an unprivileged uid, its system
# call filter and address families allow every call and socket the firmware makes (strace).
add_test(NAME package_unit_runtime
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/unit_runtime.py
                 --build-dir ${PROJECT_BINARY_DIR} --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(package_unit_runtime PROPERTIES LABELS package TIMEOUT 120 SKIP_RETURN_CODE 77)
