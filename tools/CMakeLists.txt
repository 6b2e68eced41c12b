add_subdirectory(sss-fit)
add_subdirectory(make-assets)
add_subdirectory(sss-reference)
add_subdirectory(sss-bench)
