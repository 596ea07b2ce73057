# Tests of single-shot learning.
