# The Python package `gridppo`: the native module _gridppo (pybind11) beside the pure-Python wrappers, assembled in
# the build tree as an importable package (PYTHONPATH=<build>/tools/python) and installed into site-packages.
# NO_EXTRAS: no LTO, like the rest of the build (it doubled the link time and warned inside libstdc++).
pybind11_add_module(_gridppo NO_EXTRAS module.cc training.cc vector_env.cc)
target_link_libraries(_gridppo PRIVATE gridppo::tools gridppo_flags)
set_target_properties(_gridppo PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gridppo)

set(GRIDPPO_PY_SOURCES __init__.py env_errors.py overrides.py sb3.py sb3_vec_env.py spaces.py training.py vector_env.py)
foreach(f ${GRIDPPO_PY_SOURCES})
  configure_file(gridppo/${f} ${CMAKE_CURRENT_BINARY_DIR}/gridppo/${f} COPYONLY)
endforeach()

# `cmake --install` puts the package where this interpreter imports from under the install prefix: its own
# site directory when that lies under the prefix (Debian: /usr/local -> lib/python3.X/dist-packages), else the
# standard lib/python3.X/site-packages below the prefix.
execute_process(COMMAND ${Python_EXECUTABLE} -c [=[
import os, sys, sysconfig
prefix, site = sys.argv[1], sysconfig.get_path("platlib")
print(os.path.relpath(site, prefix) if site.startswith(prefix.rstrip("/") + "/")
      else os.path.normpath(sysconfig.get_path("platlib", "posix_prefix", vars={"platbase": "."})))
]=] ${CMAKE_INSTALL_PREFIX} OUTPUT_VARIABLE GRIDPPO_PY_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(GRIDPPO_PYTHON_INSTALL_DIR ${GRIDPPO_PY_SITE} CACHE PATH "Install directory of the gridppo Python package")
install(TARGETS _gridppo LIBRARY DESTINATION ${GRIDPPO_PYTHON_INSTALL_DIR}/gridppo)
list(TRANSFORM GRIDPPO_PY_SOURCES PREPEND gridppo/ OUTPUT_VARIABLE GRIDPPO_PY_FILES)
install(FILES ${GRIDPPO_PY_FILES} DESTINATION ${GRIDPPO_PYTHON_INSTALL_DIR}/gridppo)
