"""pptutor.book: the tooling that turns the notebooks into a course.

* :mod:`~pptutor.book.execute` -- re-execute notebooks in place in a fresh, seeded kernel (``python -m pptutor execute``);
* :mod:`~pptutor.book.portable` -- strict nbval under other CPUs' math kernels (``python -m pptutor portable``);
* :mod:`~pptutor.book.exercises` -- student notebooks generated from the solution notebooks' marked blocks;
* :mod:`~pptutor.book.build` -- the static, offline Jupyter Book (``make book``);
* :mod:`~pptutor.book.lab` -- JupyterLab on localhost with the course's offline settings (``make lab``);
* :mod:`~pptutor.book.readme_figure` -- the README's picture.

Nothing here is imported by the science packages; it sits above them (CONTRIBUTING's layer diagram).
"""
