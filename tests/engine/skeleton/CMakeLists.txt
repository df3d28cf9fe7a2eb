arabesque_test(skeleton_test skeleton_test.cpp LIBS engine_skeleton)
arabesque_test(gltf_loader_test gltf_loader_test.cpp LIBS engine_skeleton TinyGLTF::TinyGLTF)
arabesque_test(limits_test limits_test.cpp LIBS engine_skeleton)
