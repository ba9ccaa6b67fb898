# SPDX-License-Identifier: Apache-2.0
# The layering of README's Architecture section, checked on the sources (label unit).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME architecture_dependencies
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_dependencies.py)
set_tests_properties(architecture_dependencies PROPERTIES LABELS unit TIMEOUT 60)
