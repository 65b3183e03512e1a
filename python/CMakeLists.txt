# The Python module `ivmesh` (DESIGN §1 python/): the compiled core ivmesh/_ivmesh*.so (module.cpp,
# pybind11 over ivmesh_lib) and the package ivmesh/__init__.py, laid out together in the build
# tree (build/python/ivmesh/, so PYTHONPATH=build/python imports it) and installed into
# IVMESH_PYTHON_INSTALL_DIR under the prefix.
set(IVMESH_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
# The CLI's option parsers (tools/) come along, so mesh() and denoise() share their rules and messages.
pybind11_add_module(ivmesh_python MODULE module.cpp ${CMAKE_SOURCE_DIR}/tools/cli.cpp
  ${CMAKE_SOURCE_DIR}/tools/mesh_options.cpp ${CMAKE_SOURCE_DIR}/tools/denoise_options.cpp
  ${CMAKE_SOURCE_DIR}/tools/backend_options.cpp ${CMAKE_SOURCE_DIR}/tools/suggest.cpp)
target_include_directories(ivmesh_python PRIVATE ${CMAKE_SOURCE_DIR}/tools)
set_target_properties(ivmesh_python PROPERTIES OUTPUT_NAME _ivmesh
  LIBRARY_OUTPUT_DIRECTORY ${IVMESH_PYTHON_BUILD_DIR}/ivmesh)
target_link_libraries(ivmesh_python PRIVATE ivmesh_lib)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/ivmesh/__init__.py ${IVMESH_PYTHON_BUILD_DIR}/ivmesh/__init__.py COPYONLY)

# Debian's python3 searches lib/python3.X/dist-packages under both /usr/local (cmake --install's
# default prefix) and /usr (the .deb's); the extension is built for that X anyway.
set(_ivmesh_py_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
set(IVMESH_PYTHON_INSTALL_DIR ${_ivmesh_py_dir} CACHE STRING "where `cmake --install` puts the ivmesh Python package (relative to the prefix)")
install(TARGETS ivmesh_python LIBRARY DESTINATION ${IVMESH_PYTHON_INSTALL_DIR}/ivmesh)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/ivmesh/__init__.py DESTINATION ${IVMESH_PYTHON_INSTALL_DIR}/ivmesh)
# The .deb: the CLI needs no Python; the module wants numpy, and meshio for to_meshio().
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}), python3-numpy" PARENT_SCOPE)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-meshio" PARENT_SCOPE)

# tests/python/test_*.py: one ctest each, run by the interpreter the module was built for, with the
# build's module first on the path.
if(IVMESH_TESTS)
  file(GLOB IVMESH_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
  foreach(t ${IVMESH_PYTHON_TESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} ${t})
    set_tests_properties(python.${name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${IVMESH_PYTHON_BUILD_DIR};IVMESH=$<TARGET_FILE:ivmesh>"
      SKIP_RETURN_CODE 77)
  endforeach()
endif()
