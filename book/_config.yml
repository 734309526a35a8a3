# Jupyter Book 1.x configuration. `make book` executes the chapters first;
# the book itself never executes notebooks and loads nothing from a CDN.
title: "Pick and Place of Novel Objects"
author: "the pptutor authors, after M. Gualtieri (2021)"
copyright: "2026"
logo: ""
only_build_toc_files: true
execute:
  execute_notebooks: "off"
parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
# The top-bar buttons are theme options: Jupyter Book 1.x passes only the repository, issues and
# edit buttons on from `html:`, and `sphinx.config.html_theme_options` below replaces its theme
# options as a whole, so they are all set there (`use_download_button` under `html:` was ignored).
html:
  comments:
    hypothesis: false
    utterances: false
launch_buttons:
  notebook_interface: "jupyterlab"
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
sphinx:
  config:
    html_static_path: ["_vendor"]  # no book/_static: Jupyter Book would inject every .js in it
    mathjax_path: "vendor/mathjax/tex-chtml.js"
    nb_ipywidgets_js:
      "vendor/require.js": {}
      "vendor/html-manager/embed-amd.js": {}
    html_theme_options:
      search_bar_text: "Search the book..."
      navigation_with_keys: false
      use_download_button: false      # no .ipynb / print-to-PDF dropdown: students open chapters/ in Lab
      use_repository_button: false
      use_issues_button: false
      use_edit_page_button: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
