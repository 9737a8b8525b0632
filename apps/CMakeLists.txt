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

# Start-up time (README, Speed): every shared library costs the command its
# loading and relocations at each start. Debian's shared HDF5 alone loads about
# thirty (curl, TLS, Kerberos, LDAP for its S3 driver); its static archive
# brings only the objects the exports use. With the C++ runtime, szip and zlib
# linked in too, the command loads only the C library, and --as-needed drops
# the shared libraries that the imported targets still name.
list(GET HDF5_C_LIBRARIES 0 SUPERCAV_HDF5_SHARED)
get_filename_component(SUPERCAV_HDF5_DIR "${SUPERCAV_HDF5_SHARED}" DIRECTORY)
find_library(SUPERCAV_HDF5_ARCHIVE NAMES libhdf5.a libhdf5_serial.a PATHS "${SUPERCAV_HDF5_DIR}" NO_DEFAULT_PATH)
find_library(SUPERCAV_SZIP_ARCHIVE NAMES libsz.a)
find_library(SUPERCAV_AEC_ARCHIVE NAMES libaec.a)
find_library(SUPERCAV_ZLIB_ARCHIVE NAMES libz.a)
if(SUPERCAV_HDF5_ARCHIVE AND SUPERCAV_SZIP_ARCHIVE AND SUPERCAV_AEC_ARCHIVE AND SUPERCAV_ZLIB_ARCHIVE)
  target_link_libraries(supercav PRIVATE "${SUPERCAV_HDF5_ARCHIVE}" "${SUPERCAV_SZIP_ARCHIVE}"
    "${SUPERCAV_AEC_ARCHIVE}" "${SUPERCAV_ZLIB_ARCHIVE}" m)
  target_link_options(supercav PRIVATE -Wl,--as-needed)
  # The shared HDF5's folder would otherwise be the command's run path.
  set_target_properties(supercav PROPERTIES SKIP_BUILD_RPATH ON)
else()
  message(STATUS "supercav: no static HDF5, szip or zlib archive found; the command links the shared libraries (slower start)")
endif()
if(SUPERCAV_LINKS_STATIC_RUNTIME)
  target_link_options(supercav PRIVATE -static-libstdc++ -static-libgcc)
endif()
