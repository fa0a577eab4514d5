"""The material editor: ``state`` (plain data and edits) and ``app`` (the ImGui window)."""
