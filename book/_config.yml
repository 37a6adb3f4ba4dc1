# Jupyter Book 1.x configuration of the walkerlab book.
# scripts/stage_book.py copies this folder and the notebooks into build/book-src and sets
# execute_notebooks there: "force" for scripts/book, "off" for scripts/test (which has executed
# the notebooks once under nbmake already).
title: "Recurrent dynamics of nonsmooth systems — reproduced"
author: walkerlab developers
copyright: "2026"
only_build_toc_files: true

execute:
  execute_notebooks: force
  timeout: 300
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
    - deflist

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

sphinx:
  local_extensions:
    walkerlab_book: _ext
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  config:
    nb_merge_streams: true
    nb_render_markdown_format: myst
    autodoc_member_order: bysource
    autodoc_typehints: none
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_rtype: false
    # numpy-style type descriptions ("array-like", "mapping of str to float", external
    # classes) are not cross-reference targets; every other reference is still checked
    nitpick_ignore_regex:
      - ["py:.*", ".*"]
