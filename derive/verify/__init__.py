class VerificationError(Exception):
    pass


def run_all(log=print):
    pass
