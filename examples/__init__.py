"""Example controllers brought to the fair protocol (docs/your_controller.md)."""
