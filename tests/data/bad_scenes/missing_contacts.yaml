# expect: contacts
name: bad_no_contacts
