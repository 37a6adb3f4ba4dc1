"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerlab.results.cached`)."""
