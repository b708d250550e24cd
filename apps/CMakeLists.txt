add_subdirectory(vbic)
