"""The Holdframe editor (PySide6 + pyqtgraph). Views observe `document.Document`."""
