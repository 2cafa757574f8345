"""The interactive editor (``skeletal edit``, DESIGN §5).

A local FastAPI server edits one document in place; the page (plain JS
modules and SVG in ``static/``) draws what the server's engine computes.

- :mod:`.engine`: items evaluated one by one, cached by their JSON and the
  definitions of the strokes they apply; pictures packed for the page.
- :mod:`.session`: the document being edited, its changes, undo/redo and
  atomic autosave.
- :mod:`.ink`: pointer samples (position, pressure, tilt) to an application
  path fitted with few cubics, a width profile and a shear profile.
- :mod:`.define`: a stroke definition made from drawn items.
- :mod:`.guard`: the token, the ``Host`` check, the security headers and
  file places the page may name.
- :mod:`.server`: the HTTP routes and the WebSocket protocol.
"""
