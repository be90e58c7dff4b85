# Modules, bottom-up; each links only to modules listed before it.
add_subdirectory(util)
add_subdirectory(camera)
add_subdirectory(io)
add_subdirectory(splat)
add_subdirectory(train)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(dsm)
