arabesque_test(pipeline_test pipeline_test.cpp LIBS engine_pipeline LABELS engine)
