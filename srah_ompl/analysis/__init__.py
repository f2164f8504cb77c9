"""Analysis of stored results: statistics, summaries and tables, the paper's figures, the
reproduction report and the figures. Reads the results database only."""
