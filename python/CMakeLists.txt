# The Python package: the pure-Python sources plus the pybind11 extension,
# assembled in ${CMAKE_BINARY_DIR}/python/supercav so that
# PYTHONPATH=<build>/python imports the whole package.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

set(SUPERCAV_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/supercav)
pybind11_add_module(_supercav MODULE bindings.cpp)
target_link_libraries(_supercav PRIVATE supercav_core)
set_target_properties(_supercav PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SUPERCAV_PY_PACKAGE})

file(GLOB SUPERCAV_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/supercav/*.py)
set(copied)
foreach(source IN LISTS SUPERCAV_PY_SOURCES)
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${SUPERCAV_PY_PACKAGE}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${SUPERCAV_PY_PACKAGE}/${name}
    DEPENDS ${source})
  list(APPEND copied ${SUPERCAV_PY_PACKAGE}/${name})
endforeach()
add_custom_target(supercav_python ALL DEPENDS ${copied} _supercav)

# Debian's layout: with --prefix /usr the package lands where /usr/bin/python3 looks.
set(SUPERCAV_PY_INSTALL_DIR lib/python3/dist-packages)
install(TARGETS _supercav LIBRARY DESTINATION ${SUPERCAV_PY_INSTALL_DIR}/supercav)
install(FILES ${SUPERCAV_PY_SOURCES} DESTINATION ${SUPERCAV_PY_INSTALL_DIR}/supercav)

if(SUPERCAV_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${CMAKE_COMMAND} -E env SUPERCAV_BUILD_DIR=${CMAKE_BINARY_DIR} MPLBACKEND=Agg
            SUPERCAV=$<TARGET_FILE:supercav> SUPERCAV_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # A sanitizer's runtime loaded before the interpreter (`make sanitize`): the
  # tests that call the engine from several Python threads, under ThreadSanitizer.
  set(SUPERCAV_PYTHON_PRELOAD "" CACHE FILEPATH "sanitizer runtime to preload into Python for the thread tests")
  if(SUPERCAV_PYTHON_PRELOAD)
    add_test(NAME python_thread_tests
      COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python MPLBACKEND=Agg
              LD_PRELOAD=${SUPERCAV_PYTHON_PRELOAD} SUPERCAV=$<TARGET_FILE:supercav>
              SUPERCAV_SOURCE_DIR=${PROJECT_SOURCE_DIR}
              ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -k thread
              ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_simulate.py)
    set_tests_properties(python_thread_tests PROPERTIES LABELS threads)
  endif()
endif()
