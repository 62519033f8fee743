# Evaluation metrics, reports and the T2M-style evaluator: unit tests on small synthetic inputs.
foreach(name metrics report evaluator ablation)
    come_add_test(NAME test_eval_${name} LABEL unit SOURCES ${name}_test.cpp LIBS come_eval
        TIMEOUT 300)
endforeach()
