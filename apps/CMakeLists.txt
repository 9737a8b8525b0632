add_executable(supercav
  main.cpp
  scenario_args.cpp
  simulate_command.cpp
  analyze_command.cpp
  sweep_command.cpp
  boundary_command.cpp
  keys_command.cpp
)
target_link_libraries(supercav PRIVATE supercav_core CLI11::CLI11)
target_compile_options(supercav PRIVATE -Wall -Wextra -Wpedantic)
install(TARGETS supercav RUNTIME DESTINATION bin)

# Start-up time: Debian's shared HDF5 loads about thirty more libraries (curl,
# TLS, Kerberos, LDAP for its S3 driver) and their relocations at every start of
# the command, about half of a paper run's wall time (README, Speed). Its static
# archive brings only the objects the exports use, and --as-needed then drops
# the shared library and everything it alone needed.
list(GET HDF5_C_LIBRARIES 0 SUPERCAV_HDF5_SHARED)
get_filename_component(SUPERCAV_HDF5_DIR "${SUPERCAV_HDF5_SHARED}" DIRECTORY)
find_library(SUPERCAV_HDF5_ARCHIVE NAMES libhdf5.a libhdf5_serial.a PATHS "${SUPERCAV_HDF5_DIR}" NO_DEFAULT_PATH)
find_library(SUPERCAV_SZIP NAMES sz)
find_package(ZLIB)
if(SUPERCAV_HDF5_ARCHIVE AND SUPERCAV_SZIP AND ZLIB_FOUND)
  target_link_libraries(supercav PRIVATE "${SUPERCAV_HDF5_ARCHIVE}" "${SUPERCAV_SZIP}" ZLIB::ZLIB m)
  target_link_options(supercav PRIVATE -Wl,--as-needed)
else()
  message(STATUS "supercav: no static HDF5 archive found; the command links the shared library (slower start)")
endif()
