"""One module per chapter notebook: its declared glue names (``GLUED``, from the table
``<stem>.csv`` beside it), and the book-layer helpers (figures, display tables) that only that
chapter uses."""

__all__: list[str] = []
