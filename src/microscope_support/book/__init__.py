"""The book layer: the PARAMS checks, the glue contract, the numbered tables, the chapters'
figures and tables, the build and the PDF (it formats and builds; no physics here)."""

__all__: list[str] = []
