add_subdirectory(score)
add_subdirectory(skeleton)
add_subdirectory(rules)
add_subdirectory(avatar)
