"""Sphinx extension: figures of the book's markdown pages drawn by the package at build time.

The introduction (book/intro.md) is a markdown page, not an executed notebook, so it cannot
glue a figure. Its drawing of the stand is a directive of this extension instead::

    ```{stand-drawing}
    :name: fig-stand
    :alt: What the drawing shows, in words.

    The caption.
    ```

It draws :func:`microscope_support.plotting.plot_stand_overview` of the thesis's design
(Table 2.2) in the six configurations of Table 2.1 into a PNG in the source tree
(``_generated/stand-drawing.png``) and sets it as an ordinary numbered figure (Sphinx's
``figure`` directive: ``:name:``, ``:alt:``, ``:width:`` and the caption work as there), in
the HTML and in the PDF alike. The drawing is made once per build.

Enabled in ``_config.yml`` (``sphinx.config.extensions``).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["DRAWING_DPI", "draw_stand_png", "setup"]

#: Resolution of the drawing [dots per inch]: the book shows figures at 100 dpi, unscaled.
DRAWING_DPI = 100
_GENERATED = "_generated"
_STAND_PNG = "stand-drawing.png"


def draw_stand_png(path: Path, dpi: int = DRAWING_DPI) -> Path:
    """Draw the stand (Table 2.2's design, every configuration of Table 2.1) into ``path``.

    Parameters
    ----------
    path : pathlib.Path
        The PNG file written (its folder is created).
    dpi : int
        Resolution [dots per inch].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from microscope_support import evaluate, load_design, plotting
    from microscope_support.model.matrices import configuration_numbers

    design = load_design()
    figure = plotting.plot_stand_overview({c: evaluate(design, c) for c in configuration_numbers()})
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi)
    plt.close(figure)
    return path


def setup(app):
    """Register the ``stand-drawing`` directive.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The Sphinx application.
    """
    from sphinx.directives.patches import Figure

    class StandDrawing(Figure):
        """``{stand-drawing}``: the figure of :func:`draw_stand_png` with a caption."""

        required_arguments = 0
        optional_arguments = 0

        def run(self):
            env = self.state.document.settings.env
            target = Path(env.srcdir) / _GENERATED / _STAND_PNG
            if not getattr(env, "_microscope_stand_drawn", False) or not target.is_file():
                draw_stand_png(target)
                env._microscope_stand_drawn = True
            # an image path starting with "/" is relative to the source tree
            self.arguments = [f"/{_GENERATED}/{_STAND_PNG}"]
            return super().run()

    app.add_directive("stand-drawing", StandDrawing)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
