shoal_test(analysis_metrics_test metrics_test.cc LIBS shoal::analysis)
