"""Placeholder."""


def main():
    """Run."""
    print('demo')
