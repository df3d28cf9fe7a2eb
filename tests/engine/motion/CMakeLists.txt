arabesque_test(motion_timing_test timing_test.cpp LIBS engine_motion)
arabesque_test(motion_curves_test curves_test.cpp LIBS engine_motion)
arabesque_test(motion_test motion_test.cpp LIBS engine_motion)
