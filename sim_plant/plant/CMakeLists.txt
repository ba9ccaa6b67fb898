# SPDX-License-Identifier: Apache-2.0
# vsa::plant: the plant physics (Eigen, fixed-size, no heap in Step), in-process API.
# vsa::plant_config: its YAML config file (config/sim_plant.yaml).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(vsa_plant
  src/environment.cpp
  src/gaussian_noise.cpp
  src/plant.cpp
  src/plant_faults.cpp
  src/plant_sim_config.cpp
  src/plant_spring_factory.cpp
  src/sensor_model.cpp
  src/small_deflection_spring.cpp
  src/spring_truth.cpp
  src/tabulated_spring.cpp
  src/torque_drive.cpp)
add_library(vsa::plant ALIAS vsa_plant)
target_include_directories(vsa_plant PUBLIC include)
target_link_libraries(vsa_plant PUBLIC vsa::config vsa::spring Eigen3::Eigen
                                PRIVATE vsa::warnings)

# The truth is the elastica (sim_plant/spring, another folder's library). Without it the plant
# still builds, with the closed-form law only.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/../spring/CMakeLists.txt")
  target_link_libraries(vsa_plant PRIVATE vsa::elastica)
  target_compile_definitions(vsa_plant PRIVATE VSA_PLANT_HAVE_ELASTICA=1)
else()
  target_compile_definitions(vsa_plant PRIVATE VSA_PLANT_HAVE_ELASTICA=0)
endif()

add_library(vsa_plant_config src/plant_config_file.cpp)
add_library(vsa::plant_config ALIAS vsa_plant_config)
target_include_directories(vsa_plant_config PUBLIC include)
target_link_libraries(vsa_plant_config PUBLIC vsa::plant vsa::config_yaml PRIVATE vsa::warnings)

if(VSA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The nominal table's error against the truth (vsa spring error): it needs the firmware's table and
# its generator (host_tools/table_gen), which every host tree has.
add_subdirectory(spring_error)
