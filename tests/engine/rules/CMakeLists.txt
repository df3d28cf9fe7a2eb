arabesque_test(rules_solver_test solver_test.cpp LIBS engine_rules)
